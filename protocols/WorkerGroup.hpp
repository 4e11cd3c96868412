#pragma once
// The processes that share one ensemble run. A plain run is a group of one; under
// `mpirun -np K grains-mpi run ...` the K ranks form the group (protocols/mpi/). The
// ensemble runner deals samples round-robin over the members, which write their part
// files into the same parts directory; member 0 prepares that directory and assembles
// the result once every member is done.
namespace grains {

class WorkerGroup {
  public:
    virtual ~WorkerGroup() = default;
    virtual int rank() const { return 0; }
    virtual int size() const { return 1; }
    // Waits until every member got here.
    virtual void barrier() const {}
    // True when `ok` holds on every member (a collective call: every member must make it).
    virtual bool allSucceeded(bool ok) const { return ok; }
};

}  // namespace grains
