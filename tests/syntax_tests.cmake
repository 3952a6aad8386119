# Unit tests of descriptors, visitors and the generator (being written).
