// Anchors the simulator library so that it links even while a concern folder is still empty.
namespace h2rat::sim {
const char* simulator_name() { return "h2rat simulator (Bullet, urdfdom, assimp, OSMesa)"; }
}  // namespace h2rat::sim
