# placeholder: owned by the io work
