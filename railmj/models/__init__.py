"""Model builders: MJCF data files plus the networks railmj adds through MjSpec."""
