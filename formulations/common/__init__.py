"""What every family shares: strict validation of input, polylines, regions (disks, sampling)."""
