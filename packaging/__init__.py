"""Build tooling for the installable extension: bundled wheels, per-platform zips, validation.

Not part of the extension itself (excluded from the zip by the manifest's ``paths_exclude_pattern``);
run it as ``python -m drapecap.packaging``.
"""
