"""What a sweep's results become: a self-contained HTML report and a Planner Arena database."""
