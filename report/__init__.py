"""Reports from a results store: tables, statistics, figures, HTML and Markdown. Imports no planner."""
