"""Seeded synthetic photographs for teaching and tests; the truth travels with the data.

Everything here follows the conventions of :mod:`numphot.rotation` (right-handed,
image vector ``(x, y, -c)``, radians, ``A`` maps a photograph's image vector into the
model/strip system). Lengths are mm **at photo scale**: the ground lies about ``c``
below the projection centres, so model coordinates and image coordinates have the
same order of magnitude (as in Molnár 1.2.2.5, where ``Bx`` is near 90-100 mm).

Point numbers (Molnár 2.2.3.1.1, examples A-F)
----------------------------------------------
A point number is ``1000*k + 10*row + m``:

* ``k`` -- the photograph in whose principal-point column the point lies
  (``k = 1`` is the left photograph of a single pair, ``k = 2`` the right one);
* ``row`` -- 1 ... ``n_rows`` from the top (``y = +d``) to the bottom (``y = -d``) of the
  photograph, evenly spaced (five rows: ``y = d, d/2, 0, -d/2, -d``);
* ``m`` -- 0 for the principal-point column (``x = 0`` in photograph ``k``), 1 for the
  intermediate column halfway to photograph ``k + 1``.

So the 15 points of a model with left photograph 1 are ``1010 ... 1050`` (near the left
principal point, ``x' = 0``), ``1011 ... 1051`` (intermediate column, ``x' = b/2``) and
``2010 ... 2050`` (near the right principal point, ``x' = b``). In a strip, the column
``(k+1)0r0`` lies in the three-fold overlap of photographs ``k, k+1, k+2`` and is the
pass-point column between models ``k`` and ``k+1`` (Molnár, Appendix III: discrepancies of
points ``3010 ... 3050`` in the connection of models 2-3 and 3-4).

Errors
------
Random errors are drawn from ``np.random.default_rng(seed)`` only. Systematic image
errors (Molnár Appendix I: film deformation, radial distortion (I.5), refraction (I.6))
enter through the ``image_error`` hook: a callable ``image_error(xy, photo) -> dxy``
returning the error in mm (shape like ``xy``) that is *added* to the true image
coordinates of photograph ``photo`` (``"left"``/``"right"`` for a pair, the photograph
number for a strip). It is applied to the points and to the four corner fiducials, so
that a fiducial transformation can recover the film deformation.
:func:`numphot.systematic.image_error_hook` builds such a callable from a film
deformation, radial distortion coefficients and refraction parameters.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from numphot._validate import count, names_arg, positive_lengths, principal_distance, real_number, seed_arg

from .rotation import angles_from_matrix, rotation_matrix

__all__ = [
    "FIDUCIALS",
    "DISTRIBUTIONS",
    "molnar_point_names",
    "parse_point_name",
    "nominal_positions",
    "Terrain",
    "terrain",
    "StereoPair",
    "pair",
    "Strip",
    "strip",
    "RandomPair",
    "random_pair",
]

#: Calibrated corner fiducials (mm) of a 23 x 23 cm photograph, numbered 1-4.
FIDUCIALS = np.array([[-110.0, 110.0], [110.0, 110.0], [110.0, -110.0], [-110.0, -110.0]])

#: Point distributions of Molnár 2.2.3.1.1 / Table 2.6 whose layout is given by the names
#: alone (regular grid positions). "D" (two points close together in the corners) has no
#: printed layout and is not included; build it with ``pair(positions=...)``.
DISTRIBUTIONS = {
    "A": ["1010", "1030", "1050", "2010", "2030", "2050"],
    "B": ["1010", "1020", "1030", "1040", "1050", "1011", "1021", "1031", "1041", "1051",
          "2010", "2020", "2030", "2040", "2050"],
    "C": ["1010", "1020", "1030", "1040", "1050", "2010", "2020", "2030", "2040", "2050"],
    "E": ["1010", "1030", "1050", "1011", "1051", "2010", "2030", "2050"],
    "F1": ["1010", "1030", "1050", "1031", "2010", "2030", "2050"],
    "F2": ["1010", "1030", "1050", "1051", "2010", "2030", "2050"],
}


# --------------------------------------------------------------------------- names
#: Range of the whole numbers whose own range a function checks after their type (a message of its own).
COUNT_ANY = 10 ** 9


def molnar_point_names(n_rows=5, photo=1, *, columns=(0, 1, 2)):
    """Point numbers of one model in Molnár's numbering (module docstring).

    Parameters
    ----------
    n_rows : int
        Rows per column (1-9); five gives Molnár's 15-point distribution "B".
    photo : int
        Number ``k`` of the left photograph of the model (>= 1).
    columns : sequence of {0, 1, 2}
        0: principal-point column of the left photograph (``k0r0``), 1: intermediate
        column (``k0r1``), 2: principal-point column of the right one (``(k+1)0r0``).

    Returns
    -------
    list of str
        Column by column, top to bottom, as in the tables of Molnár 2.2.3.1.1.

    Raises
    ------
    ValueError
        If ``n_rows`` is not in 1..9, ``photo < 1`` or a column is unknown.

    Examples
    --------
    >>> molnar_point_names(5)[:6]
    ['1010', '1020', '1030', '1040', '1050', '1011']
    >>> molnar_point_names(3, photo=2, columns=(2,))
    ['3010', '3020', '3030']
    """
    n_rows, photo = count(n_rows, "n_rows", -COUNT_ANY, COUNT_ANY), count(photo, "photo", -COUNT_ANY, COUNT_ANY)
    if not 1 <= n_rows <= 9:
        raise ValueError(f"n_rows must be between 1 and 9 (one digit of the point number); got {n_rows}.")
    if photo < 1:
        raise ValueError(f"photo numbers start at 1; got {photo}.")
    names = []
    for col in columns:
        if col not in (0, 1, 2):
            raise ValueError(f"unknown column {col!r}: use 0 (left principal point), "
                             "1 (intermediate) or 2 (right principal point).")
        k = photo + (1 if col == 2 else 0)
        m = 1 if col == 1 else 0
        names += [str(1000 * k + 10 * r + m) for r in range(1, n_rows + 1)]
    return names


def parse_point_name(name):
    """Split a Molnár point number into ``(k, row, m)`` (module docstring).

    Examples
    --------
    >>> parse_point_name("2041")
    (2, 4, 1)
    """
    s = str(name).strip()
    if not s.isdigit() or len(s) < 4 or s[-1] not in "01" or s[-2] == "0":
        raise ValueError(f"name {name!r} is not a Molnár point number 1000*k + 10*row + m "
                         "(e.g. '1010', '1031', '2050'): row 1-9, m 0 or 1.")
    v = int(s)
    return v // 1000, (v // 10) % 100, v % 10


def nominal_positions(names, *, b=90.0, d=80.0, n_rows=5, left_photo=1):
    """Nominal left-photograph positions ``(x', y')`` (mm) of Molnár point numbers.

    ``x' = (k - left_photo) * b + m * b / 2`` and ``y' = d (1 - 2 (row - 1)/(n_rows - 1))``
    (rows evenly from ``+d`` to ``-d``) for a vertical photograph over flat ground.

    Parameters
    ----------
    names : sequence of str
        Point numbers, e.g. ``DISTRIBUTIONS["E"]``.
    b : float
        Base at photo scale (mm), the distance between the principal-point columns.
    d : float
        Half the height of the point grid (mm).
    n_rows : int
        Number of rows of the grid (>= 2).
    left_photo : int
        ``k`` of the left photograph.

    Returns
    -------
    ndarray, shape (n, 2)

    Raises
    ------
    ValueError
        For a malformed name or a row larger than ``n_rows``.

    Examples
    --------
    >>> nominal_positions(["1010", "1031", "2050"], b=90, d=80)
    array([[  0.,  80.],
           [ 45.,   0.],
           [ 90., -80.]])
    """
    n_rows = count(n_rows, "n_rows", -COUNT_ANY, COUNT_ANY)
    if n_rows < 2:
        raise ValueError(f"n_rows must be at least 2 to span +-d; got {n_rows}.")
    b, d = positive_lengths(b=b, d=d)
    left_photo = count(left_photo, "left_photo", -COUNT_ANY, COUNT_ANY)
    out = []
    for nm in names_arg(names):
        k, row, m = parse_point_name(nm)
        if row > n_rows:
            raise ValueError(f"point {nm!r} is in row {row} but the grid has only {n_rows} rows.")
        out.append(((k - left_photo) * b + m * b / 2.0, d * (1.0 - 2.0 * (row - 1) / (n_rows - 1))))
    return np.array(out, dtype=float).reshape(-1, 2)


# --------------------------------------------------------------------------- terrain
@dataclass(frozen=True)
class Terrain:
    """A smooth terrain surface ``Z(X, Y)`` in the model system (mm at photo scale).

    ``Z = -height * (1 - relief * g(X, Y))`` with ``g`` a sum of three random cosine waves
    scaled to ``|g| <= 1`` (hills come closer to the camera). ``relief = 0`` is flat.
    """

    kind: str
    seed: int
    height: float
    relief: float
    wavevectors: np.ndarray = field(repr=False)
    phases: np.ndarray = field(repr=False)

    def __call__(self, X, Y):
        X, Y = np.asarray(X, float), np.asarray(Y, float)
        if self.relief == 0.0:
            return np.full(np.broadcast(X, Y).shape, -self.height)
        g = sum(np.cos(k[0] * X + k[1] * Y + p) for k, p in zip(self.wavevectors, self.phases, strict=True)) / 3.0
        return -self.height * (1.0 - self.relief * g)


def terrain(kind="flat", seed=0, *, height=152.0, relief=None):
    """A seeded terrain for simulated photographs.

    Parameters
    ----------
    kind : {"flat", "hilly"}
        "flat": the plane ``Z = -height``; "hilly": smooth random hills.
    seed : int
        Seed of ``np.random.default_rng`` (wave directions and phases).
    height : float
        Mean distance of the ground below the left projection centre (mm at photo
        scale; ``height = c`` gives image scale = model scale).
    relief : float, optional
        Relative height variation (default 0 for flat, 0.1 for hilly: +-10 % of the
        flying height).

    Returns
    -------
    Terrain
        Callable ``Z = terrain(X, Y)``.

    Raises
    ------
    ValueError
        For an unknown kind, a non-positive height or a relief outside [0, 0.5].

    Examples
    --------
    >>> t = terrain("hilly", seed=1)
    >>> z = t(np.linspace(0, 90, 5), 0.0)
    >>> bool(np.all(np.abs(z + 152.0) <= 15.2 + 1e-9))
    True
    >>> float(terrain("flat")(10.0, 20.0))
    -152.0
    """
    if kind not in ("flat", "hilly"):
        raise ValueError(f"terrain kind must be 'flat' or 'hilly'; got {kind!r}.")
    if not (np.isfinite(height) and height > 0):
        raise ValueError(f"terrain height must be a positive number of mm; got {height}.")
    if relief is None:
        relief = 0.0 if kind == "flat" else 0.1
    if not 0.0 <= relief <= 0.5:
        raise ValueError(f"relief must be between 0 and 0.5 (a fraction of the height); got {relief}.")
    rng = np.random.default_rng(seed_arg(seed))
    # wavelengths of 80-250 mm at photo scale: a few hills per model
    lam = rng.uniform(80.0, 250.0, 3)
    ang = rng.uniform(0.0, np.pi, 3)
    wavevectors = (2 * np.pi / lam)[:, None] * np.column_stack([np.cos(ang), np.sin(ang)])
    phases = rng.uniform(0.0, 2 * np.pi, 3)
    return Terrain(kind, int(seed), float(height), float(relief), wavevectors, phases)


def _resolve_terrain(t, seed, height):
    if isinstance(t, Terrain):
        return t
    if isinstance(t, str):
        return terrain(t, seed=seed, height=height)
    raise ValueError(f"terrain must be 'flat', 'hilly' or a Terrain; got {t!r}.")


def _ground_on_rays(xy, c, ter, origin=None, A=None):
    """Points where the rays of image points (x, y, -c) of a photograph meet the terrain."""
    origin = np.zeros(3) if origin is None else origin
    A = np.eye(3) if A is None else A
    d = np.column_stack([xy, np.full(len(xy), -c)]) @ np.asarray(A).T   # ray directions
    lam = np.full(len(xy), ter.height / c)
    for _ in range(100):                       # fixed point: Z(lam) = terrain(X(lam), Y(lam))
        P = origin + lam[:, None] * d
        lam_new = (ter(P[:, 0], P[:, 1]) - origin[2]) / d[:, 2]
        if np.max(np.abs(lam_new - lam)) < 1e-15 * np.max(lam):
            break
        lam = lam_new
    return origin + lam[:, None] * d


def _image(ground, origin, A, c):
    """Collinearity: image coordinates of ground points in a photograph (origin, A, c)."""
    V = (ground - origin) @ A            # rows: A^T (X - S)
    if np.any(V[:, 2] >= 0):
        raise ValueError("a simulated ground point lies above a projection centre; "
                         "reduce the terrain relief or the tilts.")
    return -c * V[:, :2] / V[:, 2:3]


def _blunder_vector(value, name):
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.size == 1:
        return np.array([0.0, arr[0]])
    if arr.size == 2:
        return arr
    raise ValueError(f"blunder for point {name!r} must be dy or (dx, dy) in mm; got {value!r}.")


def _check_image_error(image_error, xy, photo):
    if image_error is None:
        return np.zeros_like(xy)
    dxy = np.asarray(image_error(xy.copy(), photo), dtype=float)
    if dxy.shape != xy.shape or not np.all(np.isfinite(dxy)):
        raise ValueError(f"image_error(xy, {photo!r}) must return finite errors of shape "
                         f"{xy.shape} (mm); got shape {dxy.shape}.")
    return dxy


# --------------------------------------------------------------------------- pair
@dataclass
class StereoPair:
    """One simulated stereo pair with its truth (see :func:`pair`).

    Attributes
    ----------
    names : list of str
        Point numbers (module docstring).
    c : float
        Principal distance (mm), the same for both photographs.
    left, right : ndarray, shape (n, 2)
        "Measured" image coordinates (mm): truth + random errors + blunders + image_error.
    left_true, right_true : ndarray, shape (n, 2)
        Error-free image coordinates (mm).
    ground : ndarray, shape (n, 3)
        Points in the model system = left-photograph system (mm at photo scale).
    omega, phi, kappa : float
        Rotation of the right photograph (radians, Molnár 1.1).
    Bx, By, Bz : float
        Right projection centre in the model system (mm).
    sigma_x, sigma_y : float
        Standard deviations of the random image errors (mm).
    blunders : dict
        Point number -> (dx, dy) added to the right photograph (mm).
    fiducials_left, fiducials_right : ndarray, shape (4, 2)
        Measured corner fiducials (calibrated :data:`FIDUCIALS` + image_error).
    seed : int
    """

    names: list
    c: float
    left: np.ndarray
    right: np.ndarray
    left_true: np.ndarray
    right_true: np.ndarray
    ground: np.ndarray
    omega: float
    phi: float
    kappa: float
    Bx: float
    By: float
    Bz: float
    sigma_x: float = 0.0
    sigma_y: float = 0.0
    blunders: dict = field(default_factory=dict)
    fiducials_left: np.ndarray = field(default_factory=lambda: FIDUCIALS.copy(), repr=False)
    fiducials_right: np.ndarray = field(default_factory=lambda: FIDUCIALS.copy(), repr=False)
    seed: int | None = None

    @property
    def tan_tau(self):
        """Molnár (1.3): ``tan(tau) = Bz / Bx``."""
        return self.Bz / self.Bx

    @property
    def tan_nu(self):
        """Molnár (1.4): ``tan(nu) = By / Bx``."""
        return self.By / self.Bx

    @property
    def A(self):
        """Rotation matrix of the right photograph (Molnár 1.1)."""
        return rotation_matrix(self.omega, self.phi, self.kappa)

    @property
    def truth(self):
        """The five elements of relative orientation, as a dict (radians, ratios)."""
        return {"omega": self.omega, "phi": self.phi, "kappa": self.kappa,
                "tan_tau": self.tan_tau, "tan_nu": self.tan_nu}

    @property
    def normal_true(self):
        """Error-free ``(x''_0, y''_0)`` (n, 2) of the normal photograph from ``S''_0 = (Bx, 0, 0)``.

        The central projection of the ground points into a photograph parallel to the
        left one with centre on the model x axis (Molnár Fig. 1); ``y''_0 = y'`` (1.6).
        """
        G = self.ground
        return np.column_stack([-self.c * (G[:, 0] - self.Bx) / G[:, 2], -self.c * G[:, 1] / G[:, 2]])

    def index(self, name):
        """Row of point ``name``; ValueError naming the known points otherwise."""
        try:
            return self.names.index(str(name))
        except ValueError:
            raise ValueError(f"unknown point {name!r}; this pair has {', '.join(self.names)}.") from None


def pair(c=152.0, *, names=None, positions=None, b=90.0, d=80.0, n_rows=5,
         omega=None, phi=None, kappa=None, By=None, Bz=None,
         max_angle=0.05, max_base=0.05, terrain="flat", jitter=0.0,
         sigma_x=0.0, sigma_y=0.0, noise_on="both", blunders=None,
         image_error=None, seed=0):
    """Simulate one stereo pair: fixed vertical left photograph, tilted right photograph.

    The model system is the left-photograph system (Molnár 1.2.2, Fig. 1): left
    projection centre at the origin, ``A' = I``. The right projection centre is at
    ``(Bx, By, Bz)`` with ``Bx = b``, the right photograph is rotated by
    ``A = rotation_matrix(omega, phi, kappa)`` (1.1). Ground points are where the rays
    of the nominal left positions (plus ``jitter``) meet the terrain; the right image
    coordinates follow from the collinearity condition. mm and radians.

    Parameters
    ----------
    c : float
        Principal distance (mm).
    names : sequence of str, optional
        Point numbers (default: the 15 points ``molnar_point_names(n_rows)``), or a key
        of :data:`DISTRIBUTIONS` such as ``"E"``.
    positions : array_like (n, 2), optional
        Left-photograph positions (mm) overriding the nominal grid of the names.
    b, d, n_rows : float, float, int
        Base at photo scale, half grid height (mm) and rows of the grid.
    omega, phi, kappa : float, optional
        Right-photograph rotation (radians); drawn uniformly from
        ``[-max_angle, max_angle]`` if not given.
    By, Bz : float, optional
        Base components (mm); drawn uniformly from ``[-max_base*b, max_base*b]`` if
        not given.
    terrain : {"flat", "hilly"} or Terrain
        Ground surface; a string builds ``terrain(kind, seed, height=c)``.
    jitter : float
        Uniform random displacement (mm, +-jitter) of the nominal left positions.
    sigma_x, sigma_y : float
        Standard deviations (mm) of independent normal errors in x and y.
    noise_on : {"both", "right"}
        Perturb both photographs or only the right one (Molnár 2.2.3.1.2).
    blunders : dict, optional
        Point number -> ``dy`` or ``(dx, dy)`` (mm) added to the right photograph.
    image_error : callable, optional
        ``image_error(xy, photo) -> dxy`` systematic error (mm) added to the points and
        fiducials of ``photo`` in {"left", "right"} (module docstring).
    seed : int
        Seed of ``np.random.default_rng``.

    Returns
    -------
    StereoPair

    Raises
    ------
    ValueError
        For unknown names/blunder points, negative sigmas, ``c <= 0``, a bad
        ``noise_on`` or ``image_error`` result.

    Examples
    --------
    >>> p = pair(seed=3, omega=0.01, phi=-0.02, kappa=0.03, By=2.0, Bz=-1.0)
    >>> len(p.names), p.left.shape, round(p.tan_nu, 6)
    (15, (15, 2), 0.022222)
    >>> p.left[p.index("2030")].round(6) + 0.0
    array([90.,  0.])
    """
    c = principal_distance(c)
    if sigma_x < 0 or sigma_y < 0:
        raise ValueError(f"sigma_x and sigma_y must be >= 0 mm; got {sigma_x}, {sigma_y}.")
    if noise_on not in ("both", "right"):
        raise ValueError(f"noise_on must be 'both' or 'right'; got {noise_on!r}.")
    rng = np.random.default_rng(seed_arg(seed))
    if names is None:
        names = molnar_point_names(n_rows)
    elif isinstance(names, str):
        if names not in DISTRIBUTIONS:
            raise ValueError(f"unknown distribution {names!r}; use one of {sorted(DISTRIBUTIONS)} "
                             "or a list of point numbers.")
        names = DISTRIBUTIONS[names]
    names = [str(nm) for nm in names]
    if len(set(names)) != len(names):
        raise ValueError("point numbers must be unique; got duplicates in " + ", ".join(names))
    if positions is None:
        xy_n = nominal_positions(names, b=b, d=d, n_rows=n_rows)
    else:
        xy_n = np.asarray(positions, dtype=float)
        if xy_n.shape != (len(names), 2) or not np.all(np.isfinite(xy_n)):
            raise ValueError(f"positions must be finite, shape ({len(names)}, 2); got {xy_n.shape}.")
    ang = rng.uniform(-max_angle, max_angle, 3)
    bas = rng.uniform(-max_base * b, max_base * b, 2)
    omega = float(ang[0]) if omega is None else real_number(omega, "omega", "angle in radians")
    phi = float(ang[1]) if phi is None else real_number(phi, "phi", "angle in radians")
    kappa = float(ang[2]) if kappa is None else real_number(kappa, "kappa", "angle in radians")
    By = float(bas[0]) if By is None else real_number(By, "By", "base component in mm", lo=-b, hi=b)
    Bz = float(bas[1]) if Bz is None else real_number(Bz, "Bz", "base component in mm", lo=-b, hi=b)
    Bx = float(b)
    jit = rng.uniform(-jitter, jitter, xy_n.shape) if jitter else 0.0
    ter = _resolve_terrain(terrain, seed, c)

    left_true = xy_n + jit
    ground = _ground_on_rays(left_true, c, ter)
    A = rotation_matrix(omega, phi, kappa)
    S2 = np.array([Bx, By, Bz])
    right_true = _image(ground, S2, A, c)

    sig = np.array([sigma_x, sigma_y])
    e_left = rng.standard_normal(left_true.shape) * sig
    e_right = rng.standard_normal(right_true.shape) * sig
    if noise_on == "right":
        e_left[:] = 0.0
    left = left_true + e_left + _check_image_error(image_error, left_true, "left")
    right = right_true + e_right + _check_image_error(image_error, right_true, "right")
    bl = {}
    for nm, val in dict(blunders or {}).items():
        nm = str(nm)
        if nm not in names:
            raise ValueError(f"blunder on unknown point {nm!r}; the pair has {', '.join(names)}.")
        bl[nm] = tuple(_blunder_vector(val, nm))
        right[names.index(nm)] += bl[nm]
    fid_l = FIDUCIALS + _check_image_error(image_error, FIDUCIALS, "left")
    fid_r = FIDUCIALS + _check_image_error(image_error, FIDUCIALS, "right")
    return StereoPair(names, c, left, right, left_true, right_true, ground,
                      omega, phi, kappa, Bx, By, Bz, float(sigma_x), float(sigma_y), bl,
                      fid_l, fid_r, seed)


# --------------------------------------------------------------------------- strip
@dataclass
class Strip:
    """A simulated strip of ``n_models + 1`` photographs with its truth (see :func:`strip`).

    Attributes
    ----------
    c : float
        Principal distance (mm).
    names : list of str
        All point numbers of the strip.
    ground : ndarray, shape (N, 3)
        Points in the strip system = system of photograph 1 (mm at photo scale).
    stations : ndarray, shape (n_photos, 3)
        Projection centres in the strip system (photograph 1 at the origin).
    angles : ndarray, shape (n_photos, 3)
        ``(omega, phi, kappa)`` of each photograph in the strip system (radians, (1.1));
        photograph 1 is ``(0, 0, 0)``.
    images : ndarray, shape (n_photos, N, 2)
        "Measured" image coordinates (mm); NaN where a point is not on the photograph.
    images_true : ndarray, shape (n_photos, N, 2)
        Error-free image coordinates (NaN where not imaged).
    photos : list of int
        Photograph numbers ``1 ... n_models + 1`` (row ``i`` of the arrays is photo ``i + 1``).
    blunders : dict
        ``(photo, name) -> (dx, dy)`` (mm) that were added.
    fiducials : ndarray, shape (n_photos, 4, 2)
        Measured corner fiducials (calibrated + image_error).
    """

    c: float
    names: list
    ground: np.ndarray
    stations: np.ndarray
    angles: np.ndarray
    images: np.ndarray
    images_true: np.ndarray
    photos: list
    n_rows: int
    sigma_x: float = 0.0
    sigma_y: float = 0.0
    sigma_transfer: float = 0.0
    blunders: dict = field(default_factory=dict)
    fiducials: np.ndarray = field(default=None, repr=False)
    seed: int | None = None

    @property
    def n_models(self):
        return len(self.photos) - 1

    def rotation(self, photo):
        """Rotation matrix of photograph ``photo`` in the strip system (1.1)."""
        return rotation_matrix(*self.angles[self._row(photo)])

    def _row(self, photo):
        if photo not in self.photos:
            raise ValueError(f"unknown photograph {photo!r}; the strip has photos "
                             f"{self.photos[0]} ... {self.photos[-1]}.")
        return self.photos.index(photo)

    def model_names(self, j):
        """Point numbers of model ``j`` (photographs ``j`` and ``j + 1``)."""
        self._row(j), self._row(j + 1)
        return molnar_point_names(self.n_rows, photo=j)

    def pass_point_names(self, j):
        """Pass points shared by models ``j`` and ``j + 1``: the column ``(j+1)0r0``."""
        self._row(j + 2)
        return molnar_point_names(self.n_rows, photo=j, columns=(2,))

    def image(self, photo, names, *, true=False):
        """Image coordinates (n, 2) of ``names`` on photograph ``photo`` (mm)."""
        idx = [self._point(nm) for nm in names]
        arr = (self.images_true if true else self.images)[self._row(photo)][idx]
        if np.any(np.isnan(arr)):
            missing = [nm for nm, ok in zip(names, np.isfinite(arr).all(1), strict=True) if not ok]
            raise ValueError(f"points {missing} are not on photograph {photo}.")
        return arr

    def _point(self, name):
        try:
            return self.names.index(str(name))
        except ValueError:
            raise ValueError(f"unknown point {name!r} in this strip.") from None

    def model(self, j):
        """Model ``j`` as a :class:`StereoPair` with its relative-orientation truth.

        The truth refers to the left photograph ``j``: ``A = A_j^T A_{j+1}``, base
        ``A_j^T (S_{j+1} - S_j)``, ground ``A_j^T (X - S_j)``.
        """
        names = self.model_names(j)
        r0, r1 = self._row(j), self._row(j + 1)
        Aj, Ak = self.rotation(j), self.rotation(j + 1)
        om, ph, ka = (float(a) for a in angles_from_matrix(Aj.T @ Ak))
        base = Aj.T @ (self.stations[r1] - self.stations[r0])
        idx = [self._point(nm) for nm in names]
        ground = (self.ground[idx] - self.stations[r0]) @ Aj
        bl = {nm: v for (ph_, nm), v in self.blunders.items() if ph_ == j + 1 and nm in names}
        return StereoPair(names, self.c, self.image(j, names), self.image(j + 1, names),
                          self.image(j, names, true=True), self.image(j + 1, names, true=True),
                          ground, om, ph, ka, float(base[0]), float(base[1]), float(base[2]),
                          self.sigma_x, self.sigma_y, bl,
                          self.fiducials[r0], self.fiducials[r1], self.seed)


def strip(n_models=4, c=152.0, *, b=90.0, d=80.0, n_rows=5, max_angle=0.02,
          max_base=0.03, base_variation=0.02, terrain="hilly", jitter=2.0,
          sigma_x=0.0, sigma_y=0.0, sigma_transfer=0.0, blunders=None,
          image_error=None, seed=0):
    """Simulate a strip: ``n_models + 1`` photographs, 60 % overlap, Molnár point numbers.

    Photograph 1 defines the strip system (vertical, centre at the origin). Photograph
    ``k`` is at ``((k-1) b (1 + e_x), e_y, e_z)`` with ``e_x`` uniform in
    ``+-base_variation`` and ``e_y, e_z`` uniform in ``+-max_base*b``, and is tilted by
    ``omega, phi, kappa`` uniform in ``+-max_angle`` (radians). Ground points lie on the
    terrain at ``X = (k-1) b + m b/2``, ``Y = y_row`` (plus ``jitter``); a point is imaged
    on every photograph whose nominal principal point is within ``b`` of the point's
    nominal column (so columns ``k-1 ... k+1`` are on photograph ``k``).

    Image errors: every (photograph, point) measurement gets independent normal errors
    ``(sigma_x, sigma_y)``; a point measured on a photograph other than its home
    photograph ``k`` (the photograph in whose column it lies, where it was marked) gets
    in addition a point-transfer error ``sigma_transfer`` in x and y.

    Parameters
    ----------
    n_models : int
        Number of models (>= 1).
    c, b, d, n_rows : see :func:`pair`.
    max_angle, max_base, base_variation : float
        Ranges of the random tilts (rad) and of the base variations (fractions of b).
    terrain : {"flat", "hilly"} or Terrain
    jitter : float
        Uniform displacement (+-mm) of the ground points from the grid.
    sigma_x, sigma_y, sigma_transfer : float
        Standard deviations (mm).
    blunders : dict, optional
        ``(photo, name) -> dy or (dx, dy)`` added to that measurement (mm).
    image_error : callable, optional
        ``image_error(xy, photo) -> dxy`` with the photograph number (module docstring).
    seed : int

    Returns
    -------
    Strip

    Raises
    ------
    ValueError
        For ``n_models < 1``, negative sigmas, unknown blunder points or photographs.

    Examples
    --------
    >>> s = strip(3, seed=1)
    >>> s.photos, len(s.names)
    ([1, 2, 3, 4], 35)
    >>> s.pass_point_names(1)
    ['2010', '2020', '2030', '2040', '2050']
    >>> m = s.model(2); m.names[0], m.left.shape
    ('2010', (15, 2))
    """
    n_models = count(n_models, "n_models", -COUNT_ANY, COUNT_ANY)
    if n_models < 1:
        raise ValueError(f"a strip needs at least one model; got n_models={n_models}.")
    if min(sigma_x, sigma_y, sigma_transfer) < 0:
        raise ValueError("sigma_x, sigma_y and sigma_transfer must be >= 0 mm.")
    c = principal_distance(c)
    rng = np.random.default_rng(seed_arg(seed))
    n_ph = n_models + 1
    photos = list(range(1, n_ph + 1))
    k = np.arange(n_ph)
    stations = np.column_stack([
        k * b * (1 + rng.uniform(-base_variation, base_variation, n_ph)),
        rng.uniform(-max_base * b, max_base * b, n_ph),
        rng.uniform(-max_base * b, max_base * b, n_ph)])
    angles = rng.uniform(-max_angle, max_angle, (n_ph, 3))
    stations[0] = 0.0
    angles[0] = 0.0
    ter = _resolve_terrain(terrain, seed, c)

    names, home, XY = [], [], []
    ys = d * (1.0 - 2.0 * np.arange(n_rows) / (n_rows - 1))
    for ph in photos:
        for m in (0, 1):
            if m == 1 and ph == photos[-1]:
                continue
            for r in range(1, n_rows + 1):
                names.append(str(1000 * ph + 10 * r + m))
                home.append(ph)
                XY.append(((ph - 1) * b + m * b / 2.0, ys[r - 1]))
    X_nominal = np.array(XY)[:, 0]
    XY = np.array(XY) + (rng.uniform(-jitter, jitter, (len(names), 2)) if jitter else 0.0)
    ground = np.column_stack([XY, ter(XY[:, 0], XY[:, 1])])
    home = np.array(home)

    N = len(names)
    images_true = np.full((n_ph, N, 2), np.nan)
    images = np.full((n_ph, N, 2), np.nan)
    sig = np.array([sigma_x, sigma_y])
    fiducials = np.empty((n_ph, 4, 2))
    for i, ph in enumerate(photos):
        vis = np.abs(X_nominal - (ph - 1) * b) <= 1.01 * b
        A = rotation_matrix(*angles[i])
        xy = _image(ground[vis], stations[i], A, c)
        images_true[i, vis] = xy
        err = rng.standard_normal(xy.shape) * sig
        transferred = home[vis] != ph
        err[transferred] += rng.standard_normal((int(transferred.sum()), 2)) * sigma_transfer
        images[i, vis] = xy + err + _check_image_error(image_error, xy, ph)
        fiducials[i] = FIDUCIALS + _check_image_error(image_error, FIDUCIALS, ph)
    bl = {}
    for key, val in dict(blunders or {}).items():
        try:
            ph, nm = key
        except (TypeError, ValueError):
            raise ValueError(f"strip blunders are keyed by (photo, point name); got {key!r}.") from None
        nm = str(nm)
        if ph not in photos or nm not in names:
            raise ValueError(f"blunder on unknown photograph/point {key!r}.")
        i, j = photos.index(ph), names.index(nm)
        if np.isnan(images[i, j, 0]):
            raise ValueError(f"point {nm!r} is not on photograph {ph}; cannot put a blunder there.")
        bl[(ph, nm)] = tuple(_blunder_vector(val, nm))
        images[i, j] += bl[(ph, nm)]
    return Strip(c, names, ground, stations, angles, images, images_true, photos, int(n_rows),
                 float(sigma_x), float(sigma_y), float(sigma_transfer), bl, fiducials, seed)


# ----------------------------------------------------------------------------- random pairs
@dataclass(frozen=True)
class RandomPair:
    """A random pair of :func:`random_pair` (mm and radians).

    Attributes
    ----------
    c : float
        Principal distance (mm).
    H, B : float
        Flying height above the mean ground and base length (mm, ground units).
    left, right : ndarray (n, 2)
        Measured image coordinates (truth plus normal errors of ``sigma``).
    left_true, right_true : ndarray (n, 2)
        Error-free image coordinates.
    ground : ndarray (n, 3)
        Model points (left-camera system).
    truth : ndarray (5,)
        ``omega, phi, kappa, tan_tau, tan_nu``.
    sigma : float
    """

    c: float
    H: float
    B: float
    left: np.ndarray
    right: np.ndarray
    left_true: np.ndarray
    right_true: np.ndarray
    ground: np.ndarray
    truth: np.ndarray
    sigma: float


def random_pair(seed, *, max_angle=0.06, max_tan=0.08, n_points=(6, 15), relief=0.08, sigma=0.0,
                half_format=115.0):
    """A random pair over a wide range of cameras and geometries (acceptance tests).

    Left camera at the origin, vertical; right camera at ``(B, B tan_nu, B tan_tau)``
    rotated by ``omega, phi, kappa`` (1.1), each uniform in ``+-max_angle``;
    ``|tan_tau|, |tan_nu| <= max_tan``; principal distance ``c`` uniform in 85-310 mm,
    flying height ``H = c (5 ... 40)``, base ``B = H (0.3 ... 0.7)``; ``n`` points
    (uniform in ``n_points``) spread over the overlap, on ground with relief
    ``+-relief H``; each must be imaged inside both formats (the right one widened by
    half when the overlap is too narrow to hold them). Normal errors of
    ``sigma`` (mm) are added to x and y of both photographs.

    Parameters
    ----------
    seed : int
        Seed of ``np.random.default_rng``.
    max_angle, max_tan, relief, sigma, half_format : float
        Radians; dimensionless; fraction of H; mm; mm (half side of the format).
    n_points : (int, int)
        Smallest and largest number of points (inclusive, >= 5).

    Returns
    -------
    RandomPair

    Examples
    --------
    >>> p = random_pair(3)
    >>> 6 <= len(p.left) <= 15, p.truth.shape, 85 <= p.c <= 310
    (True, (5,), True)
    """
    lo_n, hi_n = (int(k) for k in n_points)
    if lo_n < 5 or hi_n < lo_n:
        raise ValueError(f"n_points must be (low, high) with 5 <= low <= high; got {n_points!r}.")
    for name, val in (("max_angle", max_angle), ("max_tan", max_tan), ("relief", relief),
                      ("sigma", sigma), ("half_format", half_format)):
        if not np.isfinite(val) or val < 0:
            raise ValueError(f"{name} must be a non-negative finite number; got {val!r}.")
    rng = np.random.default_rng(seed_arg(seed))
    c = float(rng.uniform(85.0, 310.0))
    H = c * float(rng.uniform(5.0, 40.0))
    B = H * float(rng.uniform(0.3, 0.7))
    om, ph, ka = rng.uniform(-max_angle, max_angle, 3)
    tt, tn = rng.uniform(-max_tan, max_tan, 2)
    A = rotation_matrix(om, ph, ka)
    S2 = np.array([B, B * tn, B * tt])
    n = int(rng.integers(lo_n, hi_n + 1))
    scale = H / c
    # overlap in the ground: x between B - W and W, y within +-W (W the half footprint)
    W = 0.95 * half_format * scale
    pts = []
    for attempt in range(20000):
        if len(pts) == n:
            break
        # a narrow overlap (long base, long focal length, large tilts) may leave too little
        # room inside the right format: widen it then (a wide-format right photograph)
        grow = 1.0 if attempt < 4000 else 1.5
        X = rng.uniform(B - W, W)
        Y = rng.uniform(-W, W)
        Z = -H * (1.0 + relief * rng.uniform(-1.0, 1.0))
        M = np.array([X, Y, Z])
        u1 = -c * M[:2] / M[2]
        d = A.T @ (M - S2)
        if d[2] >= 0:
            continue
        u2 = -c * d[:2] / d[2]
        if np.all(np.abs(u1) <= half_format) and np.all(np.abs(u2) <= grow * half_format):
            pts.append((M, u1, u2))
    if len(pts) < n:
        raise ValueError("random_pair: could not place the points in the overlap; use a smaller "
                         "max_angle or max_tan.")
    ground = np.array([q[0] for q in pts])
    lt = np.array([q[1] for q in pts])
    rt = np.array([q[2] for q in pts])
    left = lt + rng.normal(0.0, sigma, lt.shape) if sigma > 0 else lt.copy()
    right = rt + rng.normal(0.0, sigma, rt.shape) if sigma > 0 else rt.copy()
    return RandomPair(c, H, B, left, right, lt, rt, ground, np.array([om, ph, ka, tt, tn]), float(sigma))
