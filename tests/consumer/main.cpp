#include <dyad/core/load.hpp>

#include <iostream>

int main(int argc, char** argv)
{
    if (argc != 2) return 2;
    const dyad::Mechanism mechanism = dyad::loadMechanism(argv[1]);
    std::cout << mechanism.name() << ": " << mechanism.mobility() << " DOF\n";
    return mechanism.mobility() == 1 ? 0 : 1;
}
