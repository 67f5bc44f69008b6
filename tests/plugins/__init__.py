"""Test plugins (packages kept as source). A package, so that its conftest is `plugins.conftest`
and does not shadow tests/conftest.py as the module `conftest`."""
