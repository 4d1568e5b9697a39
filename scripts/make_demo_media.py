"""Make the demo experiment's media (a robot picture, a tone, a short video) from code.

Nothing is downloaded: the PNG and WAV are written with the standard library and numpy, the
video with ffmpeg when it is installed (``apt-get install ffmpeg``). The outputs are committed,
so this only needs to run when they change.
"""

from __future__ import annotations

import shutil
import struct
import subprocess
import sys
import wave
import zlib
from pathlib import Path

import numpy as np

OUT = Path(__file__).resolve().parents[1] / "experiments" / "demo" / "media"


def robot_picture(size: int = 240) -> np.ndarray:
    img = np.full((size, size, 3), 245, np.uint8)

    def box(x0: float, y0: float, x1: float, y1: float, colour: tuple[int, int, int]) -> None:
        img[int(y0 * size) : int(y1 * size), int(x0 * size) : int(x1 * size)] = colour

    box(0.25, 0.15, 0.75, 0.5, (90, 110, 140))  # head
    box(0.33, 0.25, 0.43, 0.35, (250, 250, 250))  # eyes
    box(0.57, 0.25, 0.67, 0.35, (250, 250, 250))
    box(0.38, 0.41, 0.62, 0.45, (40, 40, 40))  # mouth
    box(0.48, 0.05, 0.52, 0.15, (90, 110, 140))  # antenna
    box(0.3, 0.55, 0.7, 0.9, (60, 140, 90))  # body
    box(0.15, 0.58, 0.27, 0.8, (60, 140, 90))  # arms
    box(0.73, 0.58, 0.85, 0.8, (60, 140, 90))
    return img


def write_png(path: Path, pixels: np.ndarray) -> None:
    height, width, _ = pixels.shape
    raw = b"".join(b"\x00" + pixels[row].tobytes() for row in range(height))

    def chunk(kind: bytes, data: bytes) -> bytes:
        return (
            struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
        )

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(raw, 9))
        + chunk(b"IEND", b"")
    )


def write_tone(path: Path, seconds: float = 1.5, rate: int = 16000) -> None:
    t = np.arange(int(seconds * rate)) / rate
    envelope = np.minimum(1.0, np.minimum(t, seconds - t) / 0.05)
    samples = (0.3 * envelope * np.sin(2 * np.pi * 440 * t) * 32767).astype("<i2")
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(rate)
        out.writeframes(samples.tobytes())


def write_video(path: Path) -> None:
    if shutil.which("ffmpeg") is None:
        sys.exit("ffmpeg is needed for the video: apt-get install ffmpeg")
    # A green square crossing a grey field from left to right in 2 s.
    subprocess.run(
        [
            "ffmpeg",
            "-y",
            "-loglevel",
            "error",
            "-f",
            "lavfi",
            "-i",
            "color=c=0xdddddd:s=320x180:d=2:r=15",
            "-f",
            "lavfi",
            "-i",
            "color=c=0x3c8c5a:s=40x40:d=2:r=15",
            "-filter_complex",
            "[0][1]overlay=x='t*140':y=70",
            "-c:v",
            "libvpx",
            "-b:v",
            "80k",
            "-an",
            str(path),
        ],
        check=True,
    )


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    write_png(OUT / "robot.png", robot_picture())
    write_tone(OUT / "tone.wav")
    write_video(OUT / "robot.webm")
    for file in sorted(OUT.iterdir()):
        print(f"{file.name}: {file.stat().st_size} bytes")
