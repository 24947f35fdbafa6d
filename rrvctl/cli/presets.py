"""``rrvctl presets``: the shipped parameter presets."""

from __future__ import annotations

import argparse

from ..presets import DEFAULT_PRESET, list_presets
from ._options import Payload, Result, add_json


def configure_presets(p: argparse.ArgumentParser) -> None:
    add_json(p)


def run_presets(args: argparse.Namespace) -> Result:
    infos = list_presets()
    payload = {
        "default": DEFAULT_PRESET,
        "presets": [
            {"name": i.name, "kind": i.kind, "track": i.track, "citation": i.citation}
            for i in infos
        ],
    }

    def text(p: Payload) -> str:
        lines = []
        for item in p["presets"]:
            mark = " (default)" if item["name"] == p["default"] else ""
            track = f", on {item['track']}" if item["track"] else ""
            lines.append(f"{item['name']}{mark}  [{item['kind']}{track}]\n    {item['citation']}")
        return "\n".join(lines) + "\n"

    return payload, text
