// A shared library that is not an ASCARI plugin: it exports no entry point.
extern "C" int some_function() { return 42; }
