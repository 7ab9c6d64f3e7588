#pragma once
// Strict conversion of Python array-likes at the binding boundary: the dtype kind and shape are
// checked and reported in the error (TypeError / ValueError), never silently cast or truncated.
#include <string>

#include <Eigen/Core>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

namespace rapidadapt::bindings {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXi = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// A numeric (integer or floating) array of 1 or 2 dimensions, as float64.
pybind11::array_t<double, pybind11::array::c_style> float_array(const pybind11::handle& obj, const std::string& name);
// An integer array (any integer dtype; values must fit in int32), as int32.
pybind11::array_t<int, pybind11::array::c_style> int_array(const pybind11::handle& obj, const std::string& name);

void require_ndim(const pybind11::array& a, int ndim, const std::string& name, const std::string& shape_text);

Eigen::VectorXd float_vector(const pybind11::handle& obj, const std::string& name);
RowMatrixXd float_matrix(const pybind11::handle& obj, const std::string& name);
Eigen::VectorXi int_vector(const pybind11::handle& obj, const std::string& name);
RowMatrixXi int_matrix(const pybind11::handle& obj, const std::string& name);

}  // namespace rapidadapt::bindings
