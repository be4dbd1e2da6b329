# raytracer_client: see DESIGN.md; filled in by its issue.
