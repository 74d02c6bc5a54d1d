"""Example third-party missionkit action plugins (docs/plugins.md).

Two search patterns, each an `ActionSpec` registered under the `missionkit.actions`
entry-point group: `expanding_square` (the IAMSAR expanding-square search round a
datum) and `zigzag` (a zig-zag sweep along a centre line).
"""
