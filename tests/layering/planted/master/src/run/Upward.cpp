// A fixture for the layering test (tests/CMakeLists.txt, LayeringCatchesAPlantedUpwardInclude):
// run/ reaching up into dispatch/, which the map forbids. Never built.
#include "sinew/master/dispatch/Dispatcher.hpp"
