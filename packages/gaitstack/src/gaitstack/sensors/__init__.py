"""Sensors: components that observe the simulated world at their own rate (``[[sensors]]`` in a
manifest). Readings reach controllers and tasks through ``ControlContext.sensors`` and are recorded,
downsampled, into the run folder (``sensors/<id>.npz``)."""
