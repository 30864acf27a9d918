"""The package's version, in a module of its own: the package and its modules import it
from here, so no module of the package imports the package itself."""

__version__ = "0.1.0"
