"""Monte-Carlo validation: campaigns that cross-check the analytic theory in physics, their logs and reports, and log review."""
