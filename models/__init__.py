"""MJCF models shipped with afsmc (installed as the package ``afsmc._models``)."""
