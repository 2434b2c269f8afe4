#include <fmt/format.h>

#include "dyad/assur/plan.hpp"

namespace dyad {

std::string_view toString(GroupKind kind)
{
    switch (kind) {
    case GroupKind::crank: return "crank";
    case GroupKind::slider: return "slider";
    case GroupKind::revoluteDistance: return "revoluteDistance";
    case GroupKind::revoluteSlot: return "revoluteSlot";
    case GroupKind::prismaticSlot: return "prismaticSlot";
    case GroupKind::RRR: return "RRR";
    case GroupKind::RRP: return "RRP";
    case GroupKind::RPR: return "RPR";
    case GroupKind::PRP: return "PRP";
    case GroupKind::RPP: return "RPP";
    case GroupKind::triad: return "triad";
    case GroupKind::unit: return "unit";
    case GroupKind::generic: return "generic";
    }
    return "unknown";
}

std::string_view toString(SolverKind kind) { return kind == SolverKind::closedForm ? "closed-form" : "numeric"; }

std::string_view toString(Method method)
{
    switch (method) {
    case Method::plan: return "plan";
    case Method::numeric: return "numeric";
    case Method::global: return "global";
    }
    return "unknown";
}

std::string Group::label(const Mechanism& mechanism) const
{
    std::string names;
    for (LinkId l : links) {
        if (!names.empty()) names += ", ";
        names += mechanism.link(l).name;
    }
    return fmt::format("{}{{{}}}", toString(kind), names);
}

std::string groupName(const Group& group)
{
    static const char* const roman[] = {"", "I", "II", "III", "IV", "V", "VI", "VII", "VIII", "IX", "X"};
    const auto classText = [&] {
        return group.assurClass <= 10 ? std::string(roman[group.assurClass]) : std::to_string(group.assurClass);
    };
    switch (group.kind) {
    case GroupKind::crank:
    case GroupKind::slider:
    case GroupKind::revoluteDistance:
    case GroupKind::revoluteSlot:
    case GroupKind::prismaticSlot:
    case GroupKind::unit: return std::string(toString(group.kind));
    case GroupKind::triad: return "class-III triad";
    case GroupKind::generic:
        if (group.assurClass <= 0) return "driven group";
        return fmt::format("class-{} group", classText());
    default: return fmt::format("{} dyad", toString(group.kind));
    }
}

std::string groupLabel(const Mechanism& mechanism, const Group& group)
{
    if (group.kind != GroupKind::triad && group.kind != GroupKind::generic) return group.label(mechanism);
    std::string names;
    for (LinkId l : group.links) names += (names.empty() ? "" : ", ") + mechanism.link(l).name;
    return fmt::format("{}{{{}}}", groupName(group), names);
}

}  // namespace dyad
