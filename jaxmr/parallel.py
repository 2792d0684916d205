r"""Batch-axis parallelism shared by `jaxmr.montecarlo` and `jaxmr.design`.

Both map one simulation over a batch of roads. `batch_map` is `jax.vmap` of it, optionally
wrapped in `jax.shard_map` over a one-axis mesh `"batch"` (`batch_mesh`): every device runs
the vmapped simulation on its slice of the batch. Measured against the alternatives on
forced CPU devices (jax 0.10): automatic sharding through `jit` made the forward pass faster but the
gradient 8× slower, while `shard_map` over the batch axis (`check_vma=False`) made both
about 3× faster. Arguments that every element shares (the vehicle,
the damper and controller built from traced design parameters) enter as replicated inputs
(`PartitionSpec()`), so that the transpose of `shard_map` sums their cotangents over the
shards; a batch that does not divide among the devices is padded (`pad_batch`) and the
padded results are dropped.
"""

import equinox as eqx
import jax
import jax.numpy as jnp
from jax.sharding import AxisType, NamedSharding, PartitionSpec

from ._validation import check_positive_int

AXIS = "batch"
"""Name of the mesh axis the batch is sharded along."""


def batch_mesh(devices=None):
    """A one-axis mesh named `AXIS` over `devices` (default `jax.devices()`: all devices,
    those of every process in a multi-process run).

    The axis type is `AxisType.Auto`, passed explicitly: in jax 0.10 `jax.make_mesh`
    defaults to explicit axis types, and the batch code here (`vmap` inside `shard_map`) is
    written for automatic ones.
    """
    devices = jax.devices() if devices is None else list(devices)
    if not devices:
        raise ValueError("devices must name at least one device")
    return jax.make_mesh((len(devices),), (AXIS,), axis_types=(AxisType.Auto,), devices=devices)


def batch_size(tree):
    """The common leading dimension of the array leaves of `tree`.

    **Raises:** `ValueError` when `tree` has no array leaves, a scalar leaf, or leaves of
    different leading sizes.
    """
    leaves = jax.tree_util.tree_leaves(tree)
    if not leaves or any(jnp.ndim(x) == 0 for x in leaves):
        raise ValueError("a batch must be a pytree of arrays with a leading batch axis")
    sizes = {jnp.shape(x)[0] for x in leaves}
    if len(sizes) != 1:
        raise ValueError(f"the leaves of a batch must share one leading size; got {sorted(sizes)}")
    return sizes.pop()


def pad_batch(tree, multiple):
    """Pad the leading axis of every leaf of `tree` to a multiple of `multiple` by repeating
    the last element (a valid input, so the padded elements compute finite values).

    **Returns:** `(padded tree, n)` with `n` the original batch size; the tree itself when
    no padding is needed.
    """
    check_positive_int("multiple", multiple)
    n = batch_size(tree)
    pad = (-n) % multiple
    if pad == 0:
        return tree, n
    grow = lambda x: jnp.concatenate([x, jnp.repeat(x[-1:], pad, axis=0)])
    return jax.tree_util.tree_map(grow, tree), n


def batch_map(fn, mesh=None):
    """Map `fn(element, *shared)` over the leading axis of a batch.

    **Arguments:**
    - `fn`: the per-element function; it returns a pytree of arrays.
    - `mesh`: `None` for plain `jax.vmap`; a mesh from `batch_mesh` to shard the batch over
      its devices with `jax.shard_map` (`in_specs=P("batch")` for the batch,
      `P()` for the shared arguments, `out_specs=P("batch")`, `check_vma=False`).

    **Returns:** `mapped(batch, *shared)`, where `batch` is a pytree of arrays with one
    leading size `n` and each of `shared` an arbitrary pytree given to every element
    unbatched. Its array leaves (traced design parameters included) are explicit
    replicated inputs of the `shard_map`, so gradients with respect to them are summed over
    the shards; its other leaves are closed over. When `n` does not divide among the
    devices the batch is padded (`pad_batch`) and the outputs cut back to `n`. Call it
    under `jit` (`eqx.filter_jit`).
    """

    def mapped(batch, *shared):
        dynamic, static = eqx.partition(shared, eqx.is_array)

        def local(b, dyn):
            args = eqx.combine(dyn, static)
            return jax.vmap(lambda element: fn(element, *args))(b)

        if mesh is None:
            return local(batch, dynamic)
        padded, n = pad_batch(batch, mesh.size)
        spec = PartitionSpec(AXIS)
        sharded = jax.shard_map(local, mesh=mesh, in_specs=(spec, PartitionSpec()),
                                out_specs=spec, check_vma=False)  # fmt: skip
        out = sharded(padded, dynamic)
        if batch_size(padded) == n:
            return out
        return jax.tree_util.tree_map(lambda x: x[:n], out)

    return mapped


def replicated(tree, mesh):
    """Constrain the array leaves of `tree` (inside `jit`) to be replicated on every device
    of `mesh`, so that each process of a multi-process run can read the whole value back
    (`np.asarray` of an array sharded across processes raises). Identity when `mesh` is
    `None`."""
    if mesh is None:
        return tree
    sharding = NamedSharding(mesh, PartitionSpec())
    return jax.tree_util.tree_map(lambda x: jax.lax.with_sharding_constraint(x, sharding), tree)
