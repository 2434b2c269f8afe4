#include "dyad/assur/constraints.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace dyad {

bool Row::angleType() const
{
    return kind == RowKind::parallel || kind == RowKind::driveAngle || kind == RowKind::driveOrientation ||
           kind == RowKind::lockTorque;
}

bool Row::holonomic() const { return kind != RowKind::lockForce && kind != RowKind::lockTorque; }

std::vector<Row> constraintRows(const Mechanism& mechanism, std::span<const ActuatorId> actuators)
{
    std::vector<Row> rows;
    rows.reserve(2 * mechanism.joints().size() + actuators.size());
    for (std::uint32_t j = 0; j < mechanism.joints().size(); ++j) {
        const Joint& joint = mechanism.joints()[j];
        const auto add = [&](RowKind kind) { rows.push_back(Row{kind, joint.links, JointId{j}, std::nullopt}); };
        switch (joint.type) {
        case JointType::revolute:
            add(RowKind::pinX);
            add(RowKind::pinY);
            break;
        case JointType::prismatic:
            add(RowKind::parallel);
            add(RowKind::onLine);
            break;
        case JointType::slot: add(RowKind::onLine); break;
        }
    }
    for (ActuatorId id : actuators) {
        if (id.index() >= mechanism.actuators().size())
            throw std::invalid_argument(fmt::format("constraintRows: no actuator with index {}", id.index()));
        const Actuator& a = mechanism.actuator(id);
        Row row;
        row.actuator = id;
        switch (a.type) {
        case ActuatorType::angle:
            row.kind = RowKind::driveAngle;
            row.links = mechanism.joint(a.joint).links;
            break;
        case ActuatorType::slide:
            row.kind = RowKind::driveSlide;
            row.links = mechanism.joint(a.joint).links;
            break;
        case ActuatorType::orientation:
            row.kind = RowKind::driveOrientation;
            row.links = {kGround, a.link};
            break;
        case ActuatorType::distance:
            row.kind = RowKind::driveDistance;
            row.links = a.links;
            break;
        case ActuatorType::force:
            row.kind = RowKind::lockForce;
            row.links = {kGround, a.link};
            break;
        case ActuatorType::torque:
            row.kind = RowKind::lockTorque;
            row.links = {kGround, a.link};
            break;
        }
        rows.push_back(row);
    }
    return rows;
}

}  // namespace dyad
