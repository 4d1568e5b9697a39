// @vitest-environment jsdom
import { cleanup, render, screen } from "@testing-library/react";
import { afterEach, describe, expect, it } from "vitest";
import type { VideoSpec } from "../../api/types";
import { trial } from "../../test/fakeApi";
import { makeSpec } from "../../test/specs";
import { VideoStimulus } from "./VideoStimulus";

afterEach(cleanup);

function renderVideo(spec: VideoSpec) {
  render(
    <VideoStimulus trial={trial(0, spec)} spec={spec} filesBase="/files/demo/" submit={() => undefined} busy={false} rejection={null} />,
  );
}

describe("the video's captions", () => {
  it("shows `captions` as the default captions track, resolved against the experiment's folder", () => {
    renderVideo(
      makeSpec("video", { src: "media/robot.webm", captions: "./media/robot.vtt", captionsLanguage: "de", captionsLabel: "Deutsch" }),
    );
    const track = screen.getByTestId("video-captions") as HTMLTrackElement;
    expect(track.parentElement).toBe(screen.getByTestId("stimulus-video"));
    expect(track.getAttribute("kind")).toBe("captions");
    expect(track.getAttribute("src")).toBe("/files/demo/media/robot.vtt");
    expect(track.getAttribute("srclang")).toBe("de");
    expect(track.getAttribute("label")).toBe("Deutsch");
    expect(track.hasAttribute("default")).toBe(true);
  });

  it("has no track without captions", () => {
    renderVideo(makeSpec("video", { src: "media/robot.webm" }));
    expect(screen.getByTestId("stimulus-video").querySelector("track")).toBeNull();
  });
});
