#pragma once
/// \file
/// Module header of the optional CGAL component (link bpcm::cgal): meshing of 2D polygonal
/// domains and Delaunay tetrahedra of 3D point sets and convex polyhedra. Not part of
/// <bpcm/bpcm.hpp>, so that the core library never needs CGAL.

#include "bpcm/cgal/requires_cgal.hpp"

#include "bpcm/cgal/delaunay_3.hpp"
#include "bpcm/cgal/polygon_mesher.hpp"
