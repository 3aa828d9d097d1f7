"""Command-line options whose choices are the plugin registry's names.

The registry is read when an option is first parsed or its help is shown, not when
the command module is imported, so ``sparsetrav --help`` loads no plugin.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import click


class RegisteredChoice(click.Choice):
    """A ``click.Choice`` over registered names of one kind: an unknown name fails in one
    line listing the registered ones."""

    def __init__(self, kind: str, names: Callable[[], Sequence[str]] | None = None) -> None:
        self.kind = kind
        self._names = names
        super().__init__((), case_sensitive=True)

    @property
    def choices(self) -> tuple[str, ...]:  # type: ignore[override]
        if self._names is not None:
            return tuple(self._names())
        from sparsetrav.core.plugins import get_registry

        return tuple(get_registry().names(self.kind))

    @choices.setter
    def choices(self, _value: Sequence[str]) -> None:
        pass  # click.Choice.__init__ assigns; the registry is the source


def _torque_limit_models() -> list[str]:
    from sparsetrav.core.actuation import selectable_models

    return selectable_models()


def actuator_model_option(fn: Callable) -> Callable:
    """``--actuator-model NAME`` (repeatable): a registered torque-limit model to add."""
    return click.option(
        "--actuator-model", "actuator_models", multiple=True,
        type=RegisteredChoice("actuator_model", _torque_limit_models),
        help="A registered torque-limit model added to the actuation, in the order given "
             "(repeatable; same as --set env.actuator_models=[NAME,...]; its params: --set "
             "env.actuator_model_overrides=[NAME.FIELD=VALUE]).")(fn)


def with_actuator_models(overrides: tuple[str, ...], models: tuple[str, ...]) -> tuple[str, ...]:
    """The ``env.actuator_models`` override that ``--actuator-model`` means, then ``overrides``
    (so an explicit ``--set env.actuator_models=...`` wins)."""
    if not models:
        return overrides
    return (f"env.actuator_models=[{', '.join(models)}]", *overrides)
