"""The harness: suites -> trials -> isolated runs -> the SQLite results store, and the CLI."""
