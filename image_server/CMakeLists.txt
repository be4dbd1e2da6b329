# image_server: see DESIGN.md; filled in by its issue.
