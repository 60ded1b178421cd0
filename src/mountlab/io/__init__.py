"""Files in and out: system files, table files, results."""

from mountlab.io.system_file import load, loads, schema

__all__ = ["load", "loads", "schema"]
