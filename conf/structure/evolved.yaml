# An evolved structure (docs/method.md §9): a genetic pool of structures, one drawn a trial and
# inherited by every robot of it; nothing is learned in the lifetime.
mode: evolved
