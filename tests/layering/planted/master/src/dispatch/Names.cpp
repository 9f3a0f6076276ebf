// A fixture for the layering test: a run file named outside RunFiles. Never built.
const char* kName = "generations.csv";
