# The portable draws pinned.
fisherkit_add_test(NAME random_portable SOURCES test_portable.cpp LIBS fisherkit::random)
