# display_driver: see DESIGN.md; filled in by its issue.
