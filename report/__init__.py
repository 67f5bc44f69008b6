"""Reports from a results store: tables, statistics, figures, HTML, Markdown. Imports no planner."""
