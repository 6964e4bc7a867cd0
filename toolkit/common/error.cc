#include "toolkit/common/error.h"
