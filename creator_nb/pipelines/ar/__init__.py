"""AR stage: the photo's plane, models placed and walking on it, and what the photo exports."""
