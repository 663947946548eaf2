"""Config sections, one dataclass each, grouped by the part of the suite that owns them."""
