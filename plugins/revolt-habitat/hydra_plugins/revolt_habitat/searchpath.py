"""Adds revolt-habitat's configs to Hydra's search path (``simulator=habitat``)."""
from hydra.core.config_search_path import ConfigSearchPath
from hydra.plugins.search_path_plugin import SearchPathPlugin


class RevoltHabitatSearchPathPlugin(SearchPathPlugin):
    def manipulate_search_path(self, search_path: ConfigSearchPath) -> None:
        search_path.append(provider="revolt-habitat", path="pkg://revolt_habitat.conf")
