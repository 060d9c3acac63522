"""MuJoCo's C API inside numba kernels: the functions a compiled stepping loop calls, on the raw ``mjModel*`` and
``mjData*`` of the Python objects.

The ``libmujoco`` shipped in the ``mujoco`` wheel (the very library its bindings run on) is loaded into LLVM's
symbol table, and each function is a ``numba.types.ExternalFunction`` resolved by name, so a kernel that calls
them caches to disk (``@njit(cache=True)``) and loads in later processes without compiling. Pointers travel as
integers (:func:`address`; an ``mjtNum*`` as ``array.ctypes.data``); the kernels read and write the model's
arrays through the bindings' numpy views (``data.qpos``, ``data.ctrl``, ...), which are that memory, so no struct
offset is ever typed here (the contact list, whose views the bindings size at the call, and its count, a Python int
there, are located through such views: :func:`contacts`). Numba's disk cache of a kernel follows the kernel's own
file only: the compiled helpers a kernel calls live in its file (these declarations are a name and a signature,
resolved when a kernel loads).
At import the library must be the bindings' own (same ``mj_version()``) and of the
major version whose ``mujoco.h`` the signatures below are copied from; otherwise :class:`CApiError`, one line.

A kernel cannot catch a MuJoCo *error* (``mju_error``: out of arena memory and the like; warnings are counted in
``data.warning`` and checked by the caller); the drivers that use these kernels run models whose sizes are fixed.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from pathlib import Path

import llvmlite.binding as llvm
import mujoco
import numpy as np
from numba import types

from bondbench.mjcf.errors import BondbenchError

MAJOR = 4  # the MuJoCo major version of the mujoco.h the signatures below are copied from


class CApiError(BondbenchError):
    """The MuJoCo C library cannot be reached, or is not the one the signatures here describe."""


def _library() -> Path:
    """The shared library of the installed ``mujoco`` package, checked against its bindings."""
    folder = Path(mujoco.__file__).parent
    found = sorted(folder.glob("libmujoco.so*")) + sorted(folder.glob("libmujoco*.dylib"))
    if not found:
        raise CApiError(f"MuJoCo C API: no libmujoco shared library in {folder} (mujoco {mujoco.__version__})")
    path = found[0]
    lib = ctypes.CDLL(str(path))
    lib.mj_version.restype = ctypes.c_int
    version, bound = int(lib.mj_version()), int(mujoco.mj_version())
    if version != bound or bound // 1_000_000 != MAJOR or not hasattr(mujoco.MjData, "_address"):
        raise CApiError(f"MuJoCo C API: {path.name} is version {version}, the bindings {bound}; the compiled drivers "
                        f"need one library of major version {MAJOR} with the bindings' _address (reinstall mujoco "
                        f"{MAJOR}.x)")  # fmt: skip
    return path


LIBRARY = _library()
llvm.load_library_permanently(str(LIBRARY))

_P = types.intp  # every pointer argument, as an integer of pointer width
_MD = types.void(_P, _P)  # void f(const mjModel* m, mjData* d)
mj_step = types.ExternalFunction("mj_step", _MD)
mj_step1 = types.ExternalFunction("mj_step1", _MD)
mj_step2 = types.ExternalFunction("mj_step2", _MD)
mj_forward = types.ExternalFunction("mj_forward", _MD)
mj_rnePostConstraint = types.ExternalFunction("mj_rnePostConstraint", _MD)
mj_checkPos = types.ExternalFunction("mj_checkPos", _MD)
mj_checkVel = types.ExternalFunction("mj_checkVel", _MD)
mj_checkAcc = types.ExternalFunction("mj_checkAcc", _MD)
# void mj_objectAcceleration(const mjModel* m, const mjData* d, int objtype, int objid, mjtNum res[6], int flg_local)
_I = types.int32
mj_objectAcceleration = types.ExternalFunction("mj_objectAcceleration", types.void(_P, _P, _I, _I, _P, _I))
# void mj_RungeKutta(const mjModel* m, mjData* d, int N)
mj_RungeKutta = types.ExternalFunction("mj_RungeKutta", types.void(_P, _P, _I))
# void mj_getState(const mjModel* m, const mjData* d, mjtNum* state, int sig)
mj_getState = types.ExternalFunction("mj_getState", types.void(_P, _P, _P, _I))
# void mj_contactForce(const mjModel* m, const mjData* d, int id, mjtNum result[6])
mj_contactForce = types.ExternalFunction("mj_contactForce", types.void(_P, _P, _I, _P))

OBJ_SITE = int(mujoco.mjtObj.mjOBJ_SITE)
STATE_TIME = int(mujoco.mjtState.mjSTATE_TIME)


def address(obj: mujoco.MjModel | mujoco.MjData) -> int:
    """The ``mjModel*`` or ``mjData*`` behind a bindings object, for a kernel (valid while ``obj`` lives)."""
    return int(obj._address)


@dataclass(frozen=True)
class Contacts:
    """Numpy views of an mjData's contact list for a kernel (valid while the data lives): ``ncon`` (1,) int32, the
    data's contact count as MuJoCo updates it; ``frame`` (capacity, 9) and ``geom`` (capacity, 2) of every contact
    slot the arena can hold (rows below ``ncon[0]`` are the present contacts)."""

    ncon: np.ndarray
    frame: np.ndarray
    geom: np.ndarray


def contacts(data: mujoco.MjData) -> Contacts:
    """The :class:`Contacts` views of ``data``, located through the bindings: MuJoCo keeps the contact list at the
    start of the arena (``mj_clearEfc`` sets ``d->contact = d->arena`` at every collision), so the bindings' views
    of a present contact give its base and the struct's stride; ``mjdata.h`` has the sizes ``ncon, ne, nf, nl,
    nefc`` follow ``timer[]``, checked against the bindings' values. ``data`` must have a contact (its list is
    located by one): :class:`CApiError` otherwise, and if the sizes are not where the header puts them."""
    if data.ncon == 0:
        raise CApiError("MuJoCo C API: the contact list is located by a present contact, and the data has none")
    timer = data.timer.duration
    sizes = np.ctypeslib.as_array((ctypes.c_int32 * 5).from_address(timer.ctypes.data + timer.size * timer.strides[0]))
    if sizes.tolist() != [data.ncon, data.ne, data.nf, data.nl, data.nefc]:
        raise CApiError(f"MuJoCo C API: mjData's sizes are not after timer[] in mujoco {mujoco.__version__} (the "
                        f"compiled drivers need the mjdata.h of major version {MAJOR})")  # fmt: skip
    frame, geom = data.contact.frame, data.contact.geom
    capacity = data.narena // frame.strides[0]
    return Contacts(sizes[:1], np.lib.stride_tricks.as_strided(frame, (capacity, 9), frame.strides, writeable=False),
                    np.lib.stride_tricks.as_strided(geom, (capacity, 2), geom.strides, writeable=False))  # fmt: skip
