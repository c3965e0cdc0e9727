"""Zoo mechanisms: linkages.  Each function returns a gen_examples.Scene; SCENES
lists them in README order."""

from .common import *  # noqa: F401,F403

SCENES = []
