import click
@click.command("fit")
def fit_command(): pass
