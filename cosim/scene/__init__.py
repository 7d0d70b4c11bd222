"""The composition root: builds a scene's participants and wires them (the only layer that sees all others)."""
