// kinetostatics: implemented in wrenches.cpp / reactions.cpp
