"""Entry scripts of the suite: the `regrasp` command, bringup, demo, recording and reports."""
