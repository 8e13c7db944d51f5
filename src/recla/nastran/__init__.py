"""Nastran data in and out, through pyyeti's readers and writers (imported lazily)."""
