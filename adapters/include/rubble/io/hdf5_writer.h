#pragma once
/// @file
/// results.h5 and results.xdmf: the particles and contact-force networks of a run at the
/// snapshot strains, for ParaView (open results.xdmf with the "Xdmf3 Reader T").
///
/// Layout of results.h5, one group per snapshot `/frame_KKK`:
///   vertices        (V x 2, double, m)      all polygon vertices
///   topology        (int64)                 XDMF mixed topology: 3, n, n vertex ids per polygon
///   diameter_mm, speed_m_s, angle_rad (N)   per particle
///   contact_points  (2E x 2, double, m)     the two particle centres of each contact
///   contact_lines   (E x 2, int64)          indices into contact_points
///   normal_force_kn (E)                     per contact
///   attributes: axial_strain, time_s

#include "rubble/simulation.h"

#include <string>

namespace rubble::io
{

/// Writes `report.networks` to `h5_path` and the XDMF index to `xdmf_path`, which refers to
/// `h5_name` (the file name of h5_path, relative to the XDMF file). Throws rubble::Error.
void write_hdf5_results(const RunReport& report, const std::string& h5_path,
                        const std::string& h5_name, const std::string& xdmf_path);

/// A specimen run (rubble/specimen.h) to `h5_path` and its XDMF index `xdmf_path` (a
/// temporal collection over the load steps; time = the load P in kN). Layout:
///   /mesh/nodes      (N x 2, double, m)
///   /mesh/topology   (int64)   XDMF mixed topology: 3, n, n node ids per cell
///   /step_KKK/       per load step, attributes load_kn, cracked (1: fields of the cracked
///                    specimen, 0: of the uncracked one)
///     sxx_mpa, syy_mpa, sxy_mpa, sigma_3_mpa (compression +), safety_factor,
///     failure_mode (0 none, 1 tensile, 2 shear), cut (C)        per cell
///     enriched (N)                                                per node, 0 or 1
///     crack_points (K x 2, m), crack_lines (K-1 x 2, int64)       the crack polyline
void write_hdf5_specimen(const SpecimenReport& report, const std::string& h5_path,
                         const std::string& h5_name, const std::string& xdmf_path);

} // namespace rubble::io
