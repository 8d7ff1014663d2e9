#pragma once
// The mandrel with its adaptor as cylinders in the mandrel frame m: what the executor keeps
// a held needle clear of in transits and what it expects to hide the needle from the camera.
//  - The program's mandrel body (program::Program::MandrelBody, from the plan): a straight
//    mandrel as one cylinder about its axis, from `point` for `length` along `direction`; a
//    bent one as a cylinder per span of its centreline, overlapping its neighbours at the
//    joints. Radius half the largest outer diameter.
//  - A program without the body: from the adaptor's near end over the slots' extent about
//    m's z axis, radius the slots' largest distance from it (a mandrel runs past its slots,
//    so this is the lesser guard).
//  - The adaptor (a regular prism about its z axis, at T_m_a): radius its corners', over
//    its length.
// Units: metres.
#include <vector>

#include "cell/cell_config.hpp"
#include "geom/cylinder.hpp"
#include "geom/pose.hpp"
#include "program/program.hpp"

namespace stentsew::exec {

std::vector<geom::Cylinder> mandrelKeepOut(const program::Program& prog, const cell::PrismAdaptor& adaptor,
                                           const geom::Pose& T_m_a);

}  // namespace stentsew::exec
