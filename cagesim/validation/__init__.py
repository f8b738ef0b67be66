"""Monte-Carlo validation: campaigns that cross-check the analytic theory in physics, their logs and reports, and log review."""

# the energy theory registers itself in the common pipeline (cagesim.validation.campaign.THEORIES)
import cagesim.validation.energy_campaign  # noqa: E402,F401
