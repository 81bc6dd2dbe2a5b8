#include "acal/acal.h"
acal_problem p; acal_workspace w; acal_result r;
