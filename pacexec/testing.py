"""pytest plugin for pacexec (work in progress)."""
