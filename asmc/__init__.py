"""The user-facing layer of antislip-smc: what a user runs and reads (above every check).

`asmc.reference_docs` writes ``docs/reference/`` (the file formats' field reference) from the schemas.
"""
