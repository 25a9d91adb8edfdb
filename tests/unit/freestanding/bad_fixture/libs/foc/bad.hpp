// Fixture for the freestanding checker's own test: every line below must be reported.
#include <vector>
#include <iostream>
#include "yaml-cpp/yaml.h"
inline int* leak() { return new int(3); }
inline void boom() { throw 1; }
