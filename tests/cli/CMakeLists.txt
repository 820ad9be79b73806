fisherkit_add_test(NAME cli_checks SOURCES test_checks.cpp LIBS fisherkit::cli fisherkit::solvers)
