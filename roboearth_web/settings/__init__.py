"""Settings split by environment: ``base`` holds everything, ``local``, ``test`` and ``production``
adjust it. Every value a deployment changes comes from an environment variable (see README)."""
