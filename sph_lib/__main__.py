"""``python -m sph_lib``: the exercise's main job from the command line."""

from .cli import main

raise SystemExit(main())
