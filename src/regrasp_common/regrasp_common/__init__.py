"""Plumbing shared by every regrasp node and tool (no control logic lives here)."""
