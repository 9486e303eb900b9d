// PLACEHOLDER: replaced by its owner before landing.
#include <cstdio>
int main() { std::fprintf(stderr, "not built yet\n"); return 1; }
