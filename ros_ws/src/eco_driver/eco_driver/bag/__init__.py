"""Recording and replay of drives: rosbag2 directories (metadata.yaml + one .mcap), read and written
without rosbag2's C++ (the wheels do not ship it): :mod:`.writer` writes, :mod:`.reader` reads
(tolerant of truncation), :mod:`.cli` is ``eco-bag`` (info, csv, plot, play, verify)."""


class BagError(Exception):
    """A bag cannot be written or read; the message says which file and what is wrong."""
