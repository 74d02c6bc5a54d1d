"""The control step: one tick of navigation, tracks, engine, safety, guidance, command."""
