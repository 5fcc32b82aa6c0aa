"""The editor's dock panels."""
