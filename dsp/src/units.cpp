#include <usbl/dsp/units.hpp>
