// What the perception and overlay bindings share: the Pipeline with its lock, and numpy images viewed as cv::Mat.
#pragma once
#include <cstdint>
#include <mutex>
#include <string>

#include <opencv2/core.hpp>

#include "bindings.hpp"
#include "wheelchair_vs/error.hpp"
#include "wheelchair_vs/pipeline.hpp"

// A cv::Mat over the numpy buffer (no copy). Throws wvs::Error naming what is wrong.
inline cv::Mat mat_view(const py::object& obj, const char* name) {
    if (!py::isinstance<py::array>(obj))
        throw wvs::Error(std::string(name) + " must be a numpy uint8 array, not " +
                         std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
    py::array a = py::reinterpret_borrow<py::array>(obj);
    if (!a.dtype().is(py::dtype::of<uint8_t>()))
        throw wvs::Error(std::string(name) + " dtype " + std::string(py::str(a.dtype())) + " must be uint8");
    std::string shape = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) shape += (i ? ", " : "") + std::to_string(a.shape(i));
    shape += a.ndim() == 1 ? ",)" : ")";
    if (a.ndim() != 2 && !(a.ndim() == 3 && (a.shape(2) == 3 || a.shape(2) == 1)))
        throw wvs::Error(std::string(name) + " shape " + shape + " must be HxW or HxWx1 (gray) or HxWx3 (BGR)");
    if (a.size() == 0) throw wvs::Error(std::string(name) + " shape " + shape + " is empty");
    if (!(a.flags() & py::array::c_style))
        throw wvs::Error(std::string(name) + " of shape " + shape +
                         " is not C-contiguous (pass numpy.ascontiguousarray(image); no silent copy is made)");
    const int rows = static_cast<int>(a.shape(0)), cols = static_cast<int>(a.shape(1));
    const int type = (a.ndim() == 2 || a.shape(2) == 1) ? CV_8UC1 : CV_8UC3;
    return cv::Mat(rows, cols, type, const_cast<void*>(a.data()), static_cast<size_t>(a.strides(0)));
}

// The Pipeline plus a lock: step() runs without the GIL, two Python threads must not share its state.
struct PyPipeline {
    PyPipeline(const wvs::CameraModel& c, const wvs::ControlParams& p, const wvs::FeatureParams& f) : pipe(c, p, f) {}
    wvs::Pipeline pipe;
    std::mutex mu;
};
