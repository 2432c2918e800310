"""Peer simulators: other projects' scenes, scripted policies and success checks, used to
judge bidemosyn's datasets in a world it did not build (``bidemosyn peer ...``)."""
