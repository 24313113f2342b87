"""Vehicle physics of Eco Sim (report §5), pure Python: functions and blocks over them."""
