"""Local development: the embedded defaults (SQLite file, in-process jobs), debug on."""

from .base import *  # noqa: F403
from .base import env_bool

DEBUG = env_bool("DJANGO_DEBUG", True)
