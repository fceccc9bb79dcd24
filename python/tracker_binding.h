// The tracker functions of bisac._bisac (python/tracker_binding.cc).
#ifndef BISAC_PYTHON_TRACKER_BINDING_H_
#define BISAC_PYTHON_TRACKER_BINDING_H_

#include <pybind11/pybind11.h>

namespace bisac::python {

// Defines _bisac.tracker_update and _bisac.tracker_names on m.
void DefineTrackerUpdate(pybind11::module_& m);

}  // namespace bisac::python

#endif  // BISAC_PYTHON_TRACKER_BINDING_H_
