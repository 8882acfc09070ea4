"""MuJoCo's C functions for compiled code (``mjc.py``): the lowest room, used by laws/, tasks/ and sim/ alike."""
