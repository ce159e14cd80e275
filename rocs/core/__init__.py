"""Core types below every layer: observation data, the status of a value, property
definitions and the project's errors. Nothing here imports another RoCS package."""
