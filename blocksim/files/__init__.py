"""Diagram files: YAML read with line numbers (`loader`, `yamlread`), connection lines,
values by parameter kind, the restricted expressions, `--set` overrides, which files a
diagram may name (`file_refs`), and YAML written back (`dumper`)."""
