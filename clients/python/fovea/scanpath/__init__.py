"""Scanpaths of recorded sessions (docs/sessions.md): reading a recording
(session), MultiMatch and string-edit comparison (multimatch, string_edit),
figures (plot) and the `fovea-plot` / `fovea-compare` commands (cli).
Needs pyxdf to read recordings and matplotlib to draw; `import fovea` does
not import any of this."""
