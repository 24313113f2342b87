"""Eco Sim drivers and tools: teleop, scripted drivers, recorder, replay and bag tools."""

__version__ = "0.1.0"
