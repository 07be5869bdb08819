"""gaitstack-perception: terrain understanding from an onboard RGB-D camera."""
