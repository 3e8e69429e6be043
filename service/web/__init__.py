"""Static operator page."""
