# Benchmarks (not part of ctest): added with the forced-response issue.
