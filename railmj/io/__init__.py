"""What leaves a run for a person: rerun recordings and HTML report pages."""
