"""Which files of an experiment's folder ``/files/<slug>/`` may serve, and as what type.

Only stimulus media are served: a file whose type is in ``MEDIA_TYPES`` and that the
experiment's trials name (a ``src`` value, or an ``<img src>`` inside researcher HTML), or that
lies under the folder's ``media/`` subfolder. Nothing else of the folder is reachable: not the
experiment files, a database beside them, ``.env`` or any dot file, nor anything a symlink
leads to outside the folder.
"""

from __future__ import annotations

import posixpath
import re
from collections.abc import Iterator
from html.parser import HTMLParser
from pathlib import Path
from typing import Any
from urllib.parse import unquote

from server.core.experiment_file import Experiment

#: Extension -> Content-Type of every file type a stimulus can show or play: images (``image``
#: trials, ``<img>`` in HTML), video and audio (``video``/``audio`` trials, ``<video>``,
#: ``<audio>``, ``<source>``) and WebVTT captions (``<track>``). Fonts and PDFs are left out:
#: sanitised HTML has no ``<style>`` to load a font and no stimulus shows a document.
MEDIA_TYPES: dict[str, str] = {
    ".apng": "image/apng",
    ".avif": "image/avif",
    ".bmp": "image/bmp",
    ".gif": "image/gif",
    ".jpeg": "image/jpeg",
    ".jpg": "image/jpeg",
    ".png": "image/png",
    ".svg": "image/svg+xml",
    ".webp": "image/webp",
    ".m4v": "video/mp4",
    ".mov": "video/quicktime",
    ".mp4": "video/mp4",
    ".ogv": "video/ogg",
    ".webm": "video/webm",
    ".aac": "audio/aac",
    ".flac": "audio/flac",
    ".m4a": "audio/mp4",
    ".mp3": "audio/mpeg",
    ".oga": "audio/ogg",
    ".ogg": "audio/ogg",
    ".opus": "audio/ogg",
    ".wav": "audio/wav",
    ".vtt": "text/vtt",
}

#: Subfolders whose media are served whether or not a trial names them (the demo's layout;
#: for media that a trial reaches in a way the scan below cannot see).
MEDIA_FOLDERS = ("media",)

# Attributes of researcher HTML that name a media file (srcset lists several).
_URL_ATTRIBUTES = frozenset({"src", "poster", "href", "data"})
_SCHEME = re.compile(r"^[a-zA-Z][a-zA-Z\d+.-]*:|^//")
_UNSAFE = re.compile(r"[\\\x00-\x1f\x7f]")


class _Addresses(HTMLParser):
    """Collects the addresses in the URL attributes of an HTML fragment."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.found: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for name, value in attrs:
            if value is None:
                continue
            if name in _URL_ATTRIBUTES:
                self.found.append(value)
            elif name == "srcset":
                self.found += [entry.split()[0] for entry in value.split(",") if entry.split()]


def _strings(value: Any) -> Iterator[str]:
    """Every string value anywhere in a decoded JSON value."""
    if isinstance(value, str):
        yield value
    elif isinstance(value, dict):
        for item in value.values():
            yield from _strings(item)
    elif isinstance(value, list):
        for item in value:
            yield from _strings(item)


def folder_path(address: str) -> str | None:
    """The folder-relative path (``media/robot.png``) that a relative address of a trial names,
    as the browser requests it under ``/files/<slug>/``; None for absolute, root-relative or
    fragment addresses."""
    value = address.strip()
    if not value or _SCHEME.match(value) or value.startswith(("/", "#", "\\")):
        return None
    return inside_path(unquote(value.split("#", 1)[0].split("?", 1)[0]))


def inside_path(path: str) -> str | None:
    """``path`` normalised (``a/./b`` -> ``a/b``); None if it climbs out of the folder
    (``..``), names a dot file or folder, or holds a backslash or a control character."""
    if _UNSAFE.search(path):
        return None
    normal = posixpath.normpath(path)
    if normal.startswith("/") or any(part.startswith(".") for part in normal.split("/")):
        return None
    return normal


def referenced_paths(experiment: Experiment) -> frozenset[str]:
    """The folder-relative paths of media files the experiment's trials name.

    Every string value of every trial counts (a known key such as ``src`` or an unknown one
    such as RemoteHRI's ``goal_img``), and so does every URL attribute of HTML in them.
    """
    found: set[str] = set()
    for trial in experiment.trials.values():
        for text in _strings(trial.raw):
            addresses = [text]
            if "<" in text:
                parser = _Addresses()
                parser.feed(text)
                parser.close()
                addresses += parser.found
            for address in addresses:
                path = folder_path(address)
                if path is not None and media_type(path) is not None:
                    found.add(path)
    return frozenset(found)


def media_type(path: str) -> str | None:
    """The Content-Type a media file is served with, by its extension (any case); None for
    every other file."""
    return MEDIA_TYPES.get(posixpath.splitext(path)[1].lower())


def servable(folder: Path, request_path: str, referenced: frozenset[str]) -> Path | None:
    """The file ``request_path`` names inside ``folder`` if it may be served, else None.

    It must be a media file, named by a trial or under a media folder, and a regular file
    whose real path (after every symlink) is still a media file inside the folder.
    """
    path = inside_path(request_path)
    if path is None or media_type(path) is None:
        return None
    if path not in referenced and path.split("/", 1)[0] not in MEDIA_FOLDERS:
        return None
    root = folder.resolve()
    target = (root / path).resolve()
    if not target.is_relative_to(root) or not target.is_file():
        return None
    inside = target.relative_to(root).as_posix()
    if inside_path(inside) is None or media_type(inside) is None:
        return None
    return target
