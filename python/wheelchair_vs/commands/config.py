"""``wheelchair-vs config``: print a commented example chair configuration, or check one."""
from __future__ import annotations

import sys


def register(subparsers) -> None:
    p = subparsers.add_parser("config", help="print an example chair configuration (--example) or check one",
                              description="Chair configuration files (YAML) for 'wheelchair-vs run --config'.")
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--example", action="store_true", help="print a commented example YAML on stdout")
    g.add_argument("--check", metavar="CHAIR.yaml", help="validate a configuration; errors name the field")
    p.set_defaults(func=_run)


def _run(args) -> int:
    from ..config import EXAMPLE, load_config

    if args.example:
        sys.stdout.write(EXAMPLE)
        return 0
    cfg = load_config(args.check)
    print(f"{args.check}: ok (camera {cfg.camera.source}, device {cfg.device.backend}, "
          f"mode {cfg.control.mode}, h={cfg.mount.h} w={cfg.mount.w} l={cfg.mount.l})")
    return 0
