#pragma once
/// \file
/// Every header of the optional CGAL component starts here: without the bpcm::cgal target the
/// CGAL headers and libraries are not configured, so fail at once with a message that says how.

#ifndef BPCM_HAS_CGAL
#error \
    "bpcm: the CGAL meshing headers need the bpcm::cgal component: find_package(bpcm CONFIG REQUIRED COMPONENTS cgal) and target_link_libraries(<target> PRIVATE bpcm::cgal)"
#endif
