"""The paper's demonstrations, importable so that tests can check their numbers."""
